description: >
  Base thrusters fire during the composite run (variant Composite): 20 N along the base x axis
  from 3.0 to 3.25 s, then 20 N against it from 3.25 to 3.5 s. The first half gives the system
  a linear momentum of 5 N s (in base axes), the second takes it back; the base drifts by about
  5 mm meanwhile and the arm has to keep the end-effector on its path.
defaults:
  model: plant
  variable: base_wrench[1]
events:
  - {time: 3.0, action: override, value: 20.0}
  - {time: 3.25, action: override, value: -20.0}
  - {time: 3.5, action: reset}
end: 10.0
