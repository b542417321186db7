# yaml-language-server: $schema=../task_spec.schema.json
# The pick_place task with per-action templates: the goal decides the actions, the templates
# say which stages each kind of action expands into ({object}, {support}, {place} filled in).
name: pick_place_templates
description: The bottle moved to the right region, each action by the user's own template.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.5, -0.2]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8

regions:
  - name: right_region
    support: table
    center: [0.5, 0.25]
    size: [0.12, 0.12]

goal:
  - on(bottle, right_region)

templates:
  pick:
    type: serial
    name: "pick {object} off {support}"
    children:
      - {type: connect, name: reach, time_limit: 1.0}
      - {type: pick, name: "grab {object}", object: "{object}", support: "{support}", ik_solutions: 1}
  place:
    type: serial
    name: "put {object} on {place}"
    children:
      - {type: connect, name: carry}
      - {type: place, name: put down, object: "{object}", "on": "{place}", yaws: 4}

planning:
  solutions: 2
  timeout: 60
  seed: 0
