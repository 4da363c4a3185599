set terminal pngcairo size 900,600 noenhanced
set output 'plot-ct-angio-avm-cuda-1920x1080.png'
set title 'error against time: ct-angio-avm-cuda-1920x1080 (1920x1080 rays)'
set logscale xy
set xlabel 'time per image (ms)'
set ylabel 'RMSE against full kernel'
set grid
set key outside right
set xrange [0.564693:97.5574]
set arrow from 65.0382, graph 0 to 65.0382, graph 1 nohead dashtype 2
set label 'full kernel (reference)' at 65.0382, graph 0.95 right offset -0.5,0
plot 'plot-ct-angio-avm-cuda-1920x1080.dat' index 0 using 1:2 with linespoints pt 4 title 'full-focus', \
     'plot-ct-angio-avm-cuda-1920x1080.dat' index 1 using 1:2 with linespoints pt 5 title 'prefiltered', \
     'plot-ct-angio-avm-cuda-1920x1080.dat' index 2 using 1:2 with linespoints pt 6 title 'stochastic', \
     'plot-ct-angio-avm-cuda-1920x1080.dat' index 3 using 1:2 with linespoints pt 7 title 'stochastic-coherent'
