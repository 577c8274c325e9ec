# Learning curves of every policy of `marca experiment`: reward per episode,
# mean across seeds with the 95% confidence band of the mean.
# Variables: dat (episode, then mean and ci95 per policy), png, names (the
# policies, space-separated, in column order), eval_start, episodes.
set terminal pngcairo size 1000,600 enhanced font ",11"
set output png
set title "Learning curves: mean reward per episode across seeds, 95% confidence band"
set xlabel "episode"
set ylabel "reward per episode"
set key bottom right box opaque
set grid
set xrange [0.5:episodes + 0.5]
set style fill transparent solid 0.15 noborder
if (eval_start < episodes) {
  set arrow from eval_start, graph 0 to eval_start, graph 1 nohead dt 3 lc rgb "#555555"
}
n = words(names)
colors = "#1f5fbf #d06010 #209040 #9030a0 #a08000"
plot for [k=1:n] dat using 1:(column(2*k)-column(2*k+1)):(column(2*k)+column(2*k+1)) \
       with filledcurves lc rgb word(colors, k) notitle, \
     for [k=1:n] dat using 1:(column(2*k)) with lines lw 2 lc rgb word(colors, k) title word(names, k)
