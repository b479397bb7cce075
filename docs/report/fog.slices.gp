set terminal pngcairo size 720,440 font 'sans,10'
set output '/tmp/report-full/fog.slices.png'
set title 'fog.slices' noenhanced
set key outside right top
set grid
set format y '%g'
set offsets graph 0.08, graph 0.08, graph 0.12, graph 0.05
set xlabel 'device time of its passes (ms)'
set ylabel 'mean error (relative luminance)'
plot '/tmp/report-full/fog.slices.dat' index 0 using 1:2 with linespoints lw 2 pt 7 title 'cpu', '' index 0 using 1:2:3 with labels offset 0,1 notitle, \
     '/tmp/report-full/fog.slices.dat' index 1 using 1:2 with linespoints lw 2 pt 7 title 'opengl', '' index 1 using 1:2:3 with labels offset 0,1 notitle, \
     '/tmp/report-full/fog.slices.dat' index 2 using 1:2 with linespoints lw 2 pt 7 title 'vulkan', '' index 2 using 1:2:3 with labels offset 0,1 notitle
