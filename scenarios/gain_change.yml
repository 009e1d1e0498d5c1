description: >
  The position gains of the operational-space controller are raised at 10 s in the gradient run
  (variant SystemStructure): Lambda[1..3] from 20 to 200 kg/s (tunable parameters of
  controller.fmu).
defaults:
  model: controller
  action: override
events:
  - {time: 10.0, variable: "Lambda[1]", value: 200.0}
  - {time: 10.0, variable: "Lambda[2]", value: 200.0}
  - {time: 10.0, variable: "Lambda[3]", value: 200.0}
end: 20.0
