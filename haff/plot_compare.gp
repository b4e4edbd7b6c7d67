# gnuplot script: md's fields against the kinetic closure on the same scene (the quick start's
# comparison figure). Superseded by `haff compare --md RUN --plot FILE.png` (every closure,
# Kn = 1 and the calibration marked, axes fitted to md): kept only while .ci/quickstart runs it.
# usage: gnuplot -e "md='RUN/fields.csv'; th='kinetic_profile.csv'; png='compare.png'" haff/plot_compare.gp
#   md: md run's fields.csv (columns k,y_lo,y,rho,rho_sem,...,T,T_sem,...); th: the profile of
#   `haff solve --closure kinetic --scene RUN/scene -o FILE` (columns y,T,...,phi,...)
set datafile separator ","
set datafile commentschars "#"
set datafile missing ""
set terminal pngcairo size 1100,440 font ",10" noenhanced
set output png
set multiplot layout 1,2 title "md (points: mean +- sem of its runs) against the kinetic closure (line, nothing fitted)"
set xlabel "y above the plate's mean position (cm)"
set grid
set key top right
set xrange [0:*]
set ylabel "area fraction"
plot md using 3:4:5 skip 1 with yerrorbars pt 7 ps 0.6 title "md rho", \
     th using 1:7 skip 1 with lines lw 2 title "kinetic phi"
set ylabel "granular temperature (cm^2/s^2)"
set logscale y
plot md using 3:10:11 skip 1 with yerrorbars pt 7 ps 0.6 lc 2 title "md T (pooled)", \
     th using 1:2 skip 1 with lines lw 2 lc 3 title "kinetic T"
unset multiplot
