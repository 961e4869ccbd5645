# The flat of the reference study: a Sally-Anne situation between ALICE, BOB and the robot.
#
# ALICE, in the bedroom, sees BROWN_BOOK on BEDSIDE_TABLE and goes to the living room. While she
# faces away from both doors, the robot swaps BROWN_BOOK with RED_BOOK from KITCHEN_TABLE; BOB,
# in the kitchen, watches the kitchen table while it happens, then goes to the bedroom and sees
# RED_BOOK on the bedside table (no single place sees both tables). ALICE comes back to the
# robot without seeing either table: she still believes BROWN_BOOK is on BEDSIDE_TABLE (a false
# belief); BOB knows where both books are.
#
# Three rooms side by side along x (metres). Both doors are near the south end (y = 0.7) of their
# walls and the two tables sit in the far north corners, off the lines of sight through the
# doors: from the middle of the living room neither table can be seen.
#
#   y=4 +------------------+------------------+----------------+
#       |   [cupboard]     |     [shelf]      | [bst] [ bed ]  |
#       |  [k.table]       |                  |                |
#       |[counter]   BOB   |  ROBOT  ALICE    |  ALICE(start)  |
#       |                 door   [l.table]   door     [toybox] |
#   y=0 +------------------+------------------+----------------+
#      x=0               x=5                x=10             x=14

name: flat-swap
ontology: flat

# Default shapes per class (see docs/scenario-format.md, shapes): objects without their own shape.
shapes:
  Book: {box: [0.2, 0.15, 0.04]}
  Mug: {cylinder: {radius: 0.04, height: 0.1}}
  Bottle: {cylinder: {radius: 0.035, height: 0.25}}
  Ball: {cylinder: {radius: 0.06, height: 0.12}}

rooms:
  - {id: KITCHEN, type: Kitchen, min: [0, 0], max: [5, 4], height: 2.5}
  - {id: LIVING_ROOM, type: LivingRoom, min: [5, 0], max: [10, 4], height: 2.5}
  - {id: BEDROOM, type: Bedroom, min: [10, 0], max: [14, 4], height: 2.5}

doors:
  - {between: [KITCHEN, LIVING_ROOM], at: [5, 0.7], width: 0.9}
  - {between: [LIVING_ROOM, BEDROOM], at: [10, 0.7], width: 0.9}

furniture:
  # kitchen
  - id: KITCHEN_TABLE
    type: Table
    room: KITCHEN
    position: [2.0, 3.0]
    shape: {box: [1.2, 0.8, 0.75]}
  - id: KITCHEN_COUNTER
    type: Counter
    room: KITCHEN
    position: [0.45, 1.6]
    shape: {box: [0.6, 2.0, 0.9]}
  - id: KITCHEN_CUPBOARD
    type: Cupboard
    room: KITCHEN
    position: [3.8, 3.65]
    shape: {box: [1.0, 0.5, 1.0]}
    container: {open: false}
  # living room
  - id: LIVING_ROOM_TABLE
    type: Table
    room: LIVING_ROOM
    position: [8.0, 1.0]
    shape: {box: [1.0, 0.6, 0.45]}
  - id: SHELF
    type: Shelf
    room: LIVING_ROOM
    position: [7.5, 3.75]
    shape: {box: [1.2, 0.35, 1.8]}
  # bedroom
  - id: BEDSIDE_TABLE
    type: BedsideTable
    room: BEDROOM
    position: [11.4, 3.55]
    shape: {box: [0.5, 0.4, 0.55]}
  - id: BED
    type: Bed
    room: BEDROOM
    position: [12.8, 3.1]
    shape: {box: [2.0, 1.4, 0.5]}
  - id: TOY_BOX
    type: Box
    room: BEDROOM
    position: [13.4, 0.5]
    shape: {box: [0.6, 0.4, 0.4]}
    container: {open: false}

objects:
  - {id: RED_BOOK, type: Book, colour: red, on: KITCHEN_TABLE, offset: [-0.3, 0.1]}
  - {id: BROWN_BOOK, type: Book, colour: brown, on: BEDSIDE_TABLE}
  - {id: BLUE_BOOK, type: Book, colour: blue, on: SHELF, offset: [-0.3, 0]}
  - {id: GREEN_BOOK, type: Book, colour: green, on: LIVING_ROOM_TABLE, offset: [-0.25, 0]}
  - {id: RED_MUG, type: Mug, colour: red, on: KITCHEN_COUNTER, offset: [0, 0.5]}
  - {id: BLUE_MUG, type: Mug, colour: blue, on: LIVING_ROOM_TABLE, offset: [0.25, 0.1]}
  - {id: WHITE_MUG, type: Mug, colour: white, in: KITCHEN_CUPBOARD}
  - {id: GREEN_BOTTLE, type: Bottle, colour: green, on: KITCHEN_COUNTER, offset: [0, -0.5]}
  - {id: BLUE_BOTTLE, type: Bottle, colour: blue, on: SHELF, offset: [0.3, 0]}
  - {id: RED_BALL, type: Ball, colour: red, in: TOY_BOX}
  - {id: YELLOW_BALL, type: Ball, colour: yellow, on: BED, offset: [0.5, 0]}
  - {id: BLUE_BALL, type: Ball, colour: blue, position: [9.0, 3.0, 0.0]}

agents:
  robot: {id: ROBOT, position: [6.2, 2.6], yaw_deg: 0, head_height: 1.2}
  humans:
    - {id: ALICE, position: [11.0, 1.5], yaw_deg: 75}   # in the bedroom
    - {id: BOB, position: [3.6, 1.6], yaw_deg: 135}     # in the kitchen

events:
  - {look: ALICE, at: BEDSIDE_TABLE}                # she sees BROWN_BOOK there
  - {move: ALICE, to: LIVING_ROOM, yaw_deg: 90}     # she leaves, facing the north wall
  - {look: BOB, at: KITCHEN_TABLE}                  # BOB watches the kitchen table
  - {swap: [BROWN_BOOK, RED_BOOK], by: ROBOT}       # BOB sees RED_BOOK go and BROWN_BOOK come
  - {move: BOB, to: BEDROOM}                        # then BOB goes to check where RED_BOOK went
  - {look: BOB, at: BEDSIDE_TABLE}
  - {move: ALICE, to: [6.8, 2.6], yaw_deg: 90}      # she comes back to the robot, facing the shelf

tasks:
  - {id: fetch-brown-book, user: ALICE, action: bring, object: BROWN_BOOK}   # false belief
  - {id: fetch-blue-mug, user: ALICE, action: bring, object: BLUE_MUG}
  - {id: fetch-red-book, user: BOB, action: bring, object: RED_BOOK}
  - {id: tidy-green-book, user: BOB, action: move, object: GREEN_BOOK, to: SHELF}
