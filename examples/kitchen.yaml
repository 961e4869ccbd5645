# A scenario on the kitchen ontology (ontology/data/kitchen.ttl): a kitchen and a hall, cups and
# plates on a counter and in a cupboard. No code knows about cups, cupboards or materials: they
# come from the ontology. CARL watches the robot move the glass cup from the counter into the
# cupboard while ALICE is in the hall, so ALICE still believes it is on the counter.
name: kitchen-cups
ontology: kitchen
# A rule a user writes for this scenario: what is on or in furniture is in its area (ALICE
# believes the glass cup is in the preparation area, the robot knows it is in storage).
rules: [kitchen-areas.rq]

shapes:
  Cup: {cylinder: {radius: 0.04, height: 0.1}}
  Plate: {cylinder: {radius: 0.12, height: 0.02}}
  Bowl: {cylinder: {radius: 0.08, height: 0.07}}

rooms:
  - {id: KITCHEN, type: KitchenRoom, min: [0, 0], max: [5, 4]}
  - {id: HALL, type: Room, min: [5, 0], max: [8, 4]}

doors:
  - {between: [KITCHEN, HALL], at: [5, 0.6], width: 0.9}

furniture:
  - {id: COUNTER, type: Counter, room: KITCHEN, position: [0.4, 2.5], shape: {box: [0.6, 2.0, 0.9]}}
  - {id: TABLE, type: DiningTable, room: KITCHEN, position: [2.6, 2.0], shape: {box: [1.2, 0.8, 0.75]}}
  - id: CUPBOARD
    type: Cupboard
    room: KITCHEN
    position: [3.5, 3.7]
    shape: {box: [1.0, 0.4, 1.0]}
    container: {open: true}
  - id: DRAWER
    type: Drawer
    room: KITCHEN
    position: [1.5, 0.3]
    shape: {box: [0.6, 0.4, 0.7]}
    container: {open: false}

objects:
  - {id: GLASS_CUP, on: COUNTER, offset: [0, 0.5]}
  - {id: STEEL_CUP, on: TABLE, offset: [0.3, 0]}
  - {id: BLUE_CUP, on: TABLE, offset: [-0.3, 0]}
  - {id: WHITE_PLATE, in: CUPBOARD}
  - {id: BLUE_PLATE, on: COUNTER, offset: [0, -0.5]}
  - {id: GREEN_BOWL, in: DRAWER}

agents:
  robot: {id: ROBOT, position: [2.5, 1.0], yaw_deg: 90}
  humans:
    - {id: ALICE, position: [2.0, 1.2], yaw_deg: 150}
    - {id: CARL, position: [3.0, 1.0], yaw_deg: 120}

events:
  - {move: ALICE, to: HALL, yaw_deg: 0}              # she leaves the kitchen, facing away
  - {place: GLASS_CUP, in: CUPBOARD, by: ROBOT}      # CARL watches; ALICE does not
  - {close: CUPBOARD}

tasks:
  - {id: fetch-glass-cup, user: ALICE, action: bring, object: GLASS_CUP}
  - {id: tidy-blue-plate, user: CARL, action: move, object: BLUE_PLATE, to: TABLE}
