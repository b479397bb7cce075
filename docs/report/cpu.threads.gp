set terminal pngcairo size 720,440 font 'sans,10'
set output '/tmp/report-full/cpu.threads.png'
set title 'cpu.threads' noenhanced
set key outside right top
set grid
set format y '%g'
set offsets graph 0.08, graph 0.08, graph 0.12, graph 0.05
set xlabel 'point'
set ylabel 'cost (ms)'
set xtics 1
plot '/tmp/report-full/cpu.threads.dat' index 0 using 1:2 with linespoints lw 2 pt 7 title 'cpu', '' index 0 using 1:2:3 with labels offset 0,1 notitle
