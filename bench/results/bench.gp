set terminal pngcairo size 900,560
set grid
set key left top
set logscale x
set xlabel 'creatures'
set output 'step_time.png'
set logscale y
set ylabel 'median step (ms)'
set title 'tarsus crowd step time (60 Hz = 16.6 ms)'
plot 'bench.dat' index 0 using 1:2 with linespoints title '1 thread, LOD off', 'bench.dat' index 1 using 1:2 with linespoints title '1 thread, LOD on', 'bench.dat' index 2 using 1:2 with linespoints title '2 threads, LOD off', 'bench.dat' index 3 using 1:2 with linespoints title '2 threads, LOD on', 16.6 with lines dashtype 2 title '60 Hz'
set output 'cost_per_creature.png'
unset logscale y
set ylabel 'µs per creature'
set title 'cost per creature'
plot 'bench.dat' index 0 using 1:3 with linespoints title '1 thread, LOD off', 'bench.dat' index 1 using 1:3 with linespoints title '1 thread, LOD on', 'bench.dat' index 2 using 1:3 with linespoints title '2 threads, LOD off', 'bench.dat' index 3 using 1:3 with linespoints title '2 threads, LOD on'
set output 'stages.png'
unset logscale x
set style data histograms
set style histogram rowstacked
set style fill solid 0.8
set boxwidth 0.7
set xtics rotate by -45
unset logscale
set ylabel 'CPU µs per creature-step (all threads)'
set title 'stage breakdown per creature (LOD off; creatures x threads)'
plot 'stages.dat' using 2:xtic(1) title 'controller', '' using 3 title 'gait', '' using 4 title 'planner', '' using 5 title 'pelvis', '' using 6 title 'IK'
