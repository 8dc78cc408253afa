# --- pipeline: eval (config/eval.yaml)
min_iou: 0.5  # minimum IoU of a match (paper 0.5, MODD2 0.15); a number in [1e-06, 1]
matcher: optimal  # one-to-one matching: optimal (most matches, max IoU) or greedy; one of: optimal greedy
max_distance_m: 20  # ground truth farther away is ignored (paper 20 m); <= 0 off [m]; a number in [-1, 10000]
count_unknown_distance: true  # ground truth whose distance is unknown (no depth) is counted (true) or ignored; true or false
min_box_area_px2: 25  # smaller boxes are dropped (MODD2 25) [px^2]; a number in [0, 10000000]
max_inside_fraction: 0.8  # reported box dropped when this share of it lies inside a larger one; > 1 off; a number in [0, 2]
sea_edge_rules: false  # MODD2: ignore reports above the sea edge; count only GT fully below it; true or false
above_sea_edge_fraction: 0.5  # a reported box is 'mostly above' the sea edge beyond this share of its area; a number in [0, 1]
duplicate_not_false_positive: false  # MODD2: a second report on an already matched obstacle is not a false positive; true or false
ignored_ground_truth_absorbs: true  # a report on ignored ground truth (too far, above the sea edge) is not a false positive; true or false
