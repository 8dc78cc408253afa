<?xml version="1.0"?>
<opencv_storage>
<M1 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    9.4050000000000000e+02 0. 6.4020000000000005e+02 0. 941.
    4.7889999999999998e+02 0. 0. 1.</data></M1>
<D1 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -2.0999999999999999e-01 5.0000000000000003e-02
    1.0000000000000000e-03 -5.0000000000000001e-04 0.</data></D1>
<M2 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    9.3810000000000002e+02 0. 6.3670000000000005e+02 0.
    9.3939999999999998e+02 4.8119999999999999e+02 0. 0. 1.</data></M2>
<D2 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -1.9000000000000000e-01 4.0000000000000001e-02
    -8.0000000000000004e-04 4.0000000000000002e-04 0.</data></D2>
<R type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    9.9978750929671234e-01 -5.0995581365608014e-03
    -1.9973251139667782e-02 4.8995668864076601e-03
    9.9993750273432713e-01 -1.0049122835506748e-02
    2.0023248952206064e-02 9.9491272104301753e-03 9.9975001093730853e-01</data></R>
<T type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -2.0000000000000001e-01 2.0000000000000000e-03
    -1.0000000000000000e-03</data></T>
<imageSize>
  1278 958</imageSize>
</opencv_storage>
