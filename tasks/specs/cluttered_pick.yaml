# yaml-language-server: $schema=../task_spec.schema.json
# A bottle among three others whose label faces the robot: it may be grasped from the front only
# (two annotated grasps). The spec does not say that the bottle in front is in the way; the first
# plan's grasps collide with it, the pipeline learns (obstructs front_bottle bottle), and the next
# plan moves the front bottle away first.
name: cluttered_pick
description: Take the bottle to the right region; the bottle in front of it is in the way.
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
  - name: front_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.52, 0.0]}
    color: orange
    movable: true
    mass: 0.5
  - name: left_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.62, 0.11]}
    color: green
    movable: true
    mass: 0.5
  - name: right_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.62, -0.11]}
    color: yellow
    movable: true
    mass: 0.5

regions:
  - name: right_region
    support: table
    center: [0.45, 0.35]
    size: [0.1, 0.1]
  - name: left_region
    support: table
    center: [0.45, -0.35]
    size: [0.1, 0.1]

grasps:
  bottle:
    use: instead   # its label faces the robot: grasp it from the front only
    frames:
      - {xyz: [-0.004, 0.0, 0.089], rpy: [-3.1415927, -1.0471976, 0.0]}  # from the front, above
      - {xyz: [-0.003, 0.0, -0.086], rpy: [0.0, -1.5707963, 3.1415927]}  # from the front, low

goal:
  - on(bottle, right_region)

planning:
  actions:
    # carrying a bottle held from the top at the arm's full acceleration, it slips out of the
    # fingers in the physics replay (tamp simulate); carried more gently it stays put
    transfer: {velocity_scale: 0.5, acceleration_scale: 0.3}
  solutions: 1
  timeout: 120
  seed: 0
