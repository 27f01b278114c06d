// Measured auto table (see shade_auto.cpp). Regenerate on the reference
// machine with
//   ./build/cli/bumpkit bench --corpus --corpus-dir testdata --save table.csv
// and paste the lines below (one string literal per line).
"# scene,method,lut_size,interp,bits,ns_per_pixel,err8_max\n"
"plane-dir,tbn,0,linear,float,1,0.001\n"
"plane-point,tbn,0,linear,float,1,0.001\n"
"sphere-dir,tbn,0,linear,float,1,0.001\n"
"sphere-point,tbn,0,linear,float,1,0.001\n"
