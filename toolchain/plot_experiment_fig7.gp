# Fig 7 of the MARCA paper from `marca experiment`: the learnt Q of HUMAN,
# DELIBERATIVE and REACTIVE for two states that differ only in energy, one
# panel each. png: after every episode, mean across seeds; png_steps: every
# update of the state in one learning run (the lowest seed).
# Variables: dat, steps, png, png_steps, state0, state1, learned, seed,
# n0, n1, eval_start, episodes.
set terminal pngcairo size 1000,800 enhanced font ",11"
set output png
set multiplot layout 2,1 title learned.": Q values of two states (mean across seeds, after each episode)"
set grid
set key outside right
set xlabel "episode"
set ylabel "Q"
set xrange [0.5:episodes + 0.5]
# Headroom: a flat line at the top or bottom of the data must not hide in the border.
set offsets 0, 0, graph 0.06, graph 0.06
if (eval_start < episodes) {
  set arrow 1 from eval_start, graph 0 to eval_start, graph 1 nohead dt 3 lc rgb "#555555"
}
set title state0
plot dat using 1:2 with lines lw 2 lc rgb "#c03030" title "HUMAN", \
     dat using 1:3 with lines lw 2 lc rgb "#1f5fbf" title "DELIBERATIVE", \
     dat using 1:4 with lines lw 2 lc rgb "#209040" title "REACTIVE"
set title state1
plot dat using 1:5 with lines lw 2 lc rgb "#c03030" title "HUMAN", \
     dat using 1:6 with lines lw 2 lc rgb "#1f5fbf" title "DELIBERATIVE", \
     dat using 1:7 with lines lw 2 lc rgb "#209040" title "REACTIVE"
unset multiplot

set output png_steps
unset arrow 1
set xrange [*:*]
set multiplot layout 2,1 title learned.sprintf(": Q values at every update (seed %d)", seed)
set xlabel "learning step (rewards received in the run)"
# n0, n1: the number of samples of each state (a state never updated has none).
do for [w=0:1] {
  set title (w == 0 ? state0 : state1)
  if ((w == 0 ? n0 : n1) > 0) {
    unset label 1
    set xrange [*:*]
    set yrange [*:*]
    plot steps index w using 1:3 with steps lw 2 lc rgb "#c03030" title "HUMAN", \
         steps index w using 1:4 with steps lw 2 lc rgb "#1f5fbf" title "DELIBERATIVE", \
         steps index w using 1:5 with steps lw 2 lc rgb "#209040" title "REACTIVE"
  } else {
    set label 1 "this state was never updated in this run" at graph 0.5, 0.5 center
    set xrange [0:1]
    set yrange [0:1]
    plot -1 notitle
  }
}
unset multiplot
