# Turns the text file IN into a C source OUT defining `const char NAME[]` with its contents.
file(READ "${IN}" text)
string(REPLACE "\\" "\\\\" text "${text}")
string(REPLACE "\"" "\\\"" text "${text}")
string(REPLACE "\n" "\\n\"\n\"" text "${text}")
file(WRITE "${OUT}" "/* generated from ${IN} by common/embed.cmake */\nconst char ${NAME}[] =\n\"${text}\";\n")
