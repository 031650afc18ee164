# Payload sweep on the Panda (fingers locked): 10 payload masses x 10 hand goals = 100 problems.
#   pyoptc study examples/study_payload_sweep.yaml --out payload_sweep      (or --scheduler tcp://HOST:8786)
#   .venv/bin/python examples/study_payload_sweep.py                        (runs it and plots the sweep)
problem:
  robot:
    example_robot_data: panda_description/urdf/panda.urdf
    payload: {link: panda_hand, mass: 0.0, com: [0.0, 0.0, 0.1]}   # held 10 cm past the hand flange
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
  N: 20
  T: 1.0
  start: {q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]}        # "ready", at rest
  goal: {frame: panda_hand, position: [0.5, 0.0, 0.4]}             # at rest, orientation free
  costs: {effort: 1.0}
sweep:
  product:
    robot.payload.mass: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]
    goal.position:
      - [0.55, 0.0, 0.30]
      - [0.55, 0.0, 0.55]
      - [0.45, 0.30, 0.30]
      - [0.45, 0.30, 0.55]
      - [0.45, -0.30, 0.30]
      - [0.45, -0.30, 0.55]
      - [0.30, 0.45, 0.40]
      - [0.30, -0.45, 0.40]
      - [0.65, 0.15, 0.20]
      - [0.65, -0.15, 0.20]
