set terminal pngcairo size 900,600 noenhanced
set output 'plot-phantom-thesis-cuda-512x512.png'
set title 'error against time: phantom-thesis-cuda-512x512 (512x512 rays)'
set logscale xy
set xlabel 'time per image (ms)'
set ylabel 'RMSE against full kernel'
set grid
set key outside right
set xrange [0.134741:23.0422]
set arrow from 5.31987, graph 0 to 5.31987, graph 1 nohead dashtype 2
set label 'full kernel (reference)' at 5.31987, graph 0.95 right offset -0.5,0
plot 'plot-phantom-thesis-cuda-512x512.dat' index 0 using 1:2 with linespoints pt 4 title 'full-focus', \
     'plot-phantom-thesis-cuda-512x512.dat' index 1 using 1:2 with linespoints pt 5 title 'prefiltered', \
     'plot-phantom-thesis-cuda-512x512.dat' index 2 using 1:2 with linespoints pt 6 title 'progressive-stochastic', \
     'plot-phantom-thesis-cuda-512x512.dat' index 3 using 1:2 with linespoints pt 7 title 'progressive-stochastic-coherent', \
     'plot-phantom-thesis-cuda-512x512.dat' index 4 using 1:2 with linespoints pt 8 title 'random', \
     'plot-phantom-thesis-cuda-512x512.dat' index 5 using 1:2 with linespoints pt 9 title 'stochastic', \
     'plot-phantom-thesis-cuda-512x512.dat' index 6 using 1:2 with linespoints pt 10 title 'stochastic-coherent', \
     'plot-phantom-thesis-cuda-512x512.dat' index 7 using 1:2 with linespoints pt 11 title 'stochastic-no-reflection'
