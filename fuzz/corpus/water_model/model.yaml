%YAML:1.0
---
kind: tidewatch-superpixel-water-model
version: 1
feature: lab_mean
lightness_weight: 5.0000000000000000e-01
ssd_threshold: 90.
prototypes: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 40., -5., -12., 55., -8., -20., 30., -2., -6. ]
training:
   images: 4
   free_examples: 0
   obstacle_examples: 0
   ignored_examples: 0
   true_free_rate: 0.
   true_obstacle_rate: 0.
   balanced_accuracy: 0.
   slic_algorithm: SLICO
   region_size_px: 0
   slic_scale: 1.
   width_px: 0
   height_px: 0
end_of_model: 1
