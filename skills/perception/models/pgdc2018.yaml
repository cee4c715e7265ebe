# Perception model: colour ranges (OpenCV 8-bit RGB/HSV/HLS, hue 0-179), thresholds in metres.
format: dishwasher-perception-model/1
name: pgdc2018
colour:
  lut_bits: 6
  reference_rgb: [224.0, 192.0, 124.0]
  entries:
  - colour: red
    spaces: [hls]
    display_rgb: [185, 14, 13]
    ranges:
      rgb: [[28, 255], [0, 126], [0, 112]]
      hsv: [[172, 8], [136, 255], [28, 255]]
      hls: [[172, 8], [0, 198], [135, 255]]
    mean_rgb: [164.77, 17.17, 15.44]
    cov_rgb: [[2575.36, 454.2, 391.5], [454.2, 223.89, 175.37], [391.5, 175.37, 153.12]]
  - colour: clear
    mode: glass
    spaces: [hsv]
    display_rgb: [210, 197, 146]
    ranges:
      rgb: [[193, 224], [177, 216], [127, 166]]
      hsv: [[18, 30], [58, 90], [193, 224]]
      hls: [[18, 30], [162, 194], [78, 126]]
    mean_rgb: [202.98, 192.5, 144.65]
    cov_rgb: [[564.27, 475.26, 298.97], [475.26, 435.11, 275.87], [298.97, 275.87, 206.45]]
  - colour: blue
    spaces: [hsv]
    display_rgb: [35, 67, 163]
    ranges:
      rgb: [[0, 104], [0, 134], [18, 226]]
      hsv: [[105, 118], [117, 255], [18, 226]]
      hls: [[105, 118], [0, 162], [85, 255]]
    mean_rgb: [33.58, 61.65, 140.72]
    cov_rgb: [[426.04, 504.9, 742.87], [504.9, 667.57, 1073.21], [742.87, 1073.21, 2021.01]]
  - colour: green
    spaces: [hsv]
    display_rgb: [10, 55, 14]
    ranges:
      rgb: [[0, 49], [6, 169], [0, 61]]
      hsv: [[43, 80], [143, 255], [6, 169]]
      hls: [[43, 80], [0, 118], [103, 255]]
    mean_rgb: [10.79, 59.97, 14.85]
    cov_rgb: [[52.51, 96.94, 39.77], [96.94, 324.72, 102.32], [39.77, 102.32, 48.66]]
  - colour: orange
    spaces: [hsv]
    display_rgb: [255, 110, 14]
    ranges:
      rgb: [[43, 255], [0, 179], [0, 75]]
      hsv: [[6, 17], [178, 255], [43, 255]]
      hls: [[6, 17], [2, 190], [162, 255]]
    mean_rgb: [227.6, 101.75, 15.34]
    cov_rgb: [[2931.8, 1359.03, 241.46], [1359.03, 685.61, 157.44], [241.46, 157.44, 79.9]]
thresholds:
  area:
    glass: [0.00606719, 0.0118885]
    dish: [0.0147461, 0.0304832]
    bowl: [0.00895393, 0.017772]
    cutlery: [0.000800088, 0.00328966]
  point_area:
    threshold: 0.00322517
    low: 0.00124394
    high: 0.0193143
    errors: 0
  cutlery_height:
    threshold: 0.0539231
    low: 0.00905924
    high: 0.106111
    errors: 0
  cutlery_ratio:
    threshold: 0.703262
    low: 0.303531
    high: 1.0
    errors: 2
  dish_height:
    threshold: 0.0455695
    low: 0.0265752
    high: 0.0641172
    errors: 0
  glass_depth_fraction: null
  glass_radius: 0.0342291
segmentation:
  scale: 2
  close_kernel: 5
  dilate_kernel: 3
  min_pixels: 10
  join_gap: 4
  enclosed_fraction: 0.8
  blend_fraction: 0.35
  see_through_open: 3
  roi_margin: 8
  min_area: 0.0003
  max_area: 0.25
geometry:
  grid_step: 8
  table_z_range: [0.25, 1.6]
  max_tilt_deg: 20.0
  ransac_iterations: 64
  inlier_distance: 0.008
  max_object_height: 0.35
  max_object_radius: 0.3
  min_depth_fraction: 0.3
  min_points: 20
  max_points: 600
  height_percentile: 97.0
