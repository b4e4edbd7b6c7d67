# Turns the text file IN into a C source OUT defining `const char NAME[]` with its contents and
# a terminating NUL, as a byte array (a string literal over 4095 characters is not portable
# C11: -Woverlength-strings).
file(READ "${IN}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "((0x[0-9a-f][0-9a-f],){16})" "\\1\n" bytes "${bytes}")
file(WRITE "${OUT}" "/* generated from ${IN} by common/embed.cmake */\nconst char ${NAME}[] = {\n${bytes}0x00};\n")
