# yaml-language-server: $schema=../task_spec.schema.json
# A non-monotonic task: the goal asks for the box to stay where it stands (in front_region) and
# for the bottle behind it to go to the right region. The bottle's label faces the robot: it is
# grasped from the front only (two annotated grasps), and the box is in the way of both. The
# first plan (just move the bottle) fails; the pipeline learns that the box blocks the bottle
# while it stands in front_region, (obstructs-from box front_region bottle), and the next plan
# moves the box (26 cm tall, taller than the bottle) away, takes the bottle to the right, and puts the box back: it undoes a goal
# that held at the start and achieves it again.
name: nonmonotonic
description: Move the bottle behind the box to the right; the box must end where it started.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.62, 0.0]}
    color: blue
    movable: true
    mass: 0.5
  - name: box
    shape: {type: box, size: [0.06, 0.12, 0.26]}
    pose: {on: table, xy: [0.52, 0.0]}
    color: orange
    movable: true
    mass: 0.3

regions:
  - {name: front_region, support: table, center: [0.52, 0.0], size: [0.04, 0.04]}
  - {name: right_region, support: table, center: [0.45, 0.35], size: [0.1, 0.1]}
  - {name: left_region, support: table, center: [0.45, -0.35], size: [0.1, 0.1]}

grasps:
  bottle:
    use: instead   # its label faces the robot: grasp it from the front only
    frames:
      - {xyz: [-0.004, 0.0, 0.089], rpy: [-3.1415927, -1.0471976, 0.0]}  # from the front, above
      - {xyz: [-0.003, 0.0, -0.086], rpy: [0.0, -1.5707963, 3.1415927]}  # from the front, low

goal:
  - on(bottle, right_region)
  - on(box, front_region)

planning:
  solutions: 1
  timeout: 120
  seed: 0
