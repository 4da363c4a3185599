set terminal pngcairo size 900,600 noenhanced
set output 'plot-bonsai-cuda-1920x1080.png'
set title 'error against time: bonsai-cuda-1920x1080 (1920x1080 rays)'
set logscale xy
set xlabel 'time per image (ms)'
set ylabel 'RMSE against full kernel'
set grid
set key outside right
set xrange [0.438656:86.2778]
set arrow from 31.5137, graph 0 to 31.5137, graph 1 nohead dashtype 2
set label 'full kernel (reference)' at 31.5137, graph 0.95 right offset -0.5,0
plot 'plot-bonsai-cuda-1920x1080.dat' index 0 using 1:2 with linespoints pt 4 title 'full-focus', \
     'plot-bonsai-cuda-1920x1080.dat' index 1 using 1:2 with linespoints pt 5 title 'progressive-stochastic', \
     'plot-bonsai-cuda-1920x1080.dat' index 2 using 1:2 with linespoints pt 6 title 'random', \
     'plot-bonsai-cuda-1920x1080.dat' index 3 using 1:2 with linespoints pt 7 title 'stochastic', \
     'plot-bonsai-cuda-1920x1080.dat' index 4 using 1:2 with linespoints pt 8 title 'stochastic-no-reflection'
