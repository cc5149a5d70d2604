# The crop verifier's contract (read by src/workzone/verify/crop_verifier.cpp).
input: 24
context: 1.25
min_side: 8.0
fill: 114
# Features after the pixels: box h / H, log(h / w), centre row / H, bottom row / H, the proposal's
# score, then one-hot of the proposal's class in this order:
proposal_classes: ["Cone", "Drum", "Vertical Panel", "Tubular Marker", "Barricade", "Barrier", "Temporary Traffic Control Sign", "Arrow Board", "Worker", "Work Equipment"]
classes:
  - {name: background, roadwork: null}
  - {name: cone, roadwork: "Cone"}
  - {name: drum, roadwork: "Drum"}
  - {name: channelizer, roadwork: "Vertical Panel"}
  - {name: barricade, roadwork: "Barricade"}
  - {name: ttc_sign, roadwork: "Temporary Traffic Control Sign"}
  - {name: arrow_board, roadwork: "Arrow Board"}
  - {name: worker, roadwork: "Worker"}
  - {name: equipment, roadwork: "Work Equipment"}
