set terminal pngcairo size 900,600 noenhanced
set output 'plot-phantom-thesis-cuda-512x512.png'
set title 'error against time: phantom-thesis-cuda-512x512 (512x512 rays)'
set logscale xy
set xlabel 'time per image (ms)'
set ylabel 'RMSE against full kernel'
set grid
set key outside right
set xrange [1.03198:682.87]
set arrow from 455.247, graph 0 to 455.247, graph 1 nohead dashtype 2
set label 'full kernel (reference)' at 455.247, graph 0.95 right offset -0.5,0
plot 'plot-phantom-thesis-cuda-512x512.dat' index 0 using 1:2 with linespoints pt 4 title 'stochastic'
