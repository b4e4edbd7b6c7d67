# gnuplot script: the QI profile written by `haff solve -o FILE.csv`.
# usage: gnuplot -e "csv='profile.csv'; png='profile.png'" haff/plot_profile.gp
set datafile separator ","
set datafile commentschars "#"
set terminal pngcairo size 1000,420 font ",10" noenhanced
set output png
set multiplot layout 1,2 title "Haff QI solution (haff solve): ".csv
set xlabel "y (cm)"
set logscale y
set grid
set format y "%g"
set ylabel "T (cm^2/s^2)"
plot csv using 1:2 with linespoints pt 7 ps 0.5 title "T(y)"
set ylabel "s (cm)"
plot csv using 1:4 with linespoints pt 7 ps 0.5 lc 2 title "s(y) = t d T / (g (H - y))"
unset multiplot
