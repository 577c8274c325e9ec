# Fig 6 of the MARCA paper from `marca experiment`: reward per episode of the
# learned policy (solid) and the intuitive rule (dashed), mean across seeds
# with a +-1 sd band. Variables (gnuplot -e): dat, png, learned, title_text,
# eval_start (the first evaluation episode - 0.5), episodes.
set terminal pngcairo size 1000,600 enhanced font ",11"
set output png
set title title_text
set xlabel "episode"
set ylabel "reward per episode (sum over decision steps)"
set key bottom right box opaque
set grid
set xrange [0.5:episodes + 0.5]
set style fill transparent solid 0.18 noborder
if (eval_start < episodes) {
  set arrow from eval_start, graph 0 to eval_start, graph 1 nohead dt 3 lc rgb "#555555"
  set label "evaluation (greedy, frozen) " at eval_start, graph 0.97 right tc rgb "#555555"
}
plot dat using 1:($2-$3):($2+$3) with filledcurves lc rgb "#1f5fbf" notitle, \
     dat using 1:($4-$5):($4+$5) with filledcurves lc rgb "#d06010" notitle, \
     dat using 1:2 with lines lw 2 dt 1 lc rgb "#1f5fbf" title learned." (mean +- sd across seeds)", \
     dat using 1:4 with lines lw 2 dt 2 lc rgb "#d06010" title "intuitive rule (mean +- sd across seeds)"
