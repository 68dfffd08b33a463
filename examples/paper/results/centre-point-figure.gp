set terminal pngcairo size 900,560 font "sans,11"
set output 'docs/figures/validation-centre-point.png'
set title "Reference scenario, centre point: simulated bit and sample temperatures (icedrill)"
set xlabel "time [s]"; set ylabel "temperature [°C]"
set key at 74,-127 box opaque; set grid
set arrow from 80, graph 0 to 80, graph 1 nohead dt 3 lc rgb "gray"
set yrange [-185:-110]
plot 'examples/paper/results/centre-point-series.dat' index 0 u 1:2 w l lw 2 lc rgb "#c0392b" t "bit, G_r 3 GPa", \
     '' index 0 u 1:3 w l lw 2 lc rgb "#2471a3" t "sample, G_r 3 GPa", \
     '' index 2 u 1:2 w l lw 1.5 dt 2 lc rgb "#c0392b" t "bit, G_r 40 MPa", \
     '' index 2 u 1:3 w l lw 1.5 dt 2 lc rgb "#2471a3" t "sample, G_r 40 MPa", \
     '+' u (80):(-123.02) w p pt 7 ps 1.5 lc rgb "#c0392b" t "paper, bit at 80 s (-123.02)", \
     '+' u (80):(-152.23) w p pt 7 ps 1.5 lc rgb "#2471a3" t "paper, sample at 80 s (-152.23)"
