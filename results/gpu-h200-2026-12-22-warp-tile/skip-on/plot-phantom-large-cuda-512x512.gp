set terminal pngcairo size 900,600 noenhanced
set output 'plot-phantom-large-cuda-512x512.png'
set title 'error against time: phantom-large-cuda-512x512 (512x512 rays)'
set logscale xy
set xlabel 'time per image (ms)'
set ylabel 'RMSE against full kernel'
set grid
set key outside right
set xrange [0.143595:6.03878]
set arrow from 4.02586, graph 0 to 4.02586, graph 1 nohead dashtype 2
set label 'full kernel (reference)' at 4.02586, graph 0.95 right offset -0.5,0
plot 'plot-phantom-large-cuda-512x512.dat' index 0 using 1:2 with linespoints pt 4 title 'full-focus', \
     'plot-phantom-large-cuda-512x512.dat' index 1 using 1:2 with linespoints pt 5 title 'prefiltered', \
     'plot-phantom-large-cuda-512x512.dat' index 2 using 1:2 with linespoints pt 6 title 'stochastic', \
     'plot-phantom-large-cuda-512x512.dat' index 3 using 1:2 with linespoints pt 7 title 'stochastic-coherent'
