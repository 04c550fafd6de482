# A table-top scene for operator commands (seed 000, Sections III.A, IV and V.C): several blocks that differ
# in colour, size and in what they stand on, so that noun phrases must be resolved against the scene.
#
#   mgc parse grammars/tabletop.mg "pick up the blue block"                        # one match
#   mgc parse grammars/tabletop.mg "pick up the red block"                         # two red blocks: error
#   mgc parse grammars/tabletop.mg "pick up the red block from the table"          # the one on the table
#   mgc parse grammars/tabletop.mg "pick up the green block from the table"        # none: error
#   mgc parse grammars/tabletop.mg "pick up the big red block and the small blue block"
#   mgc plan  grammars/tabletop.mg "fetch the big red block and the small blue block"

domain tabletop

types object, block < object, ball < object, location, table < location
objects red_big: block; red_small: block; blue_small: block; green_big: block; ball1: ball;
        table1: table; ground: location

predicates near(o: object), located(o: object), hand_empty, hand_at(o: object), grasped(o: object),
           lifted(o: object), stowed(o: object), on(o: object, l: location),
           red(o: object), blue(o: object), green(o: object), big(o: object), small(o: object)

init red(red_big), big(red_big), on(red_big, table1),
     red(red_small), small(red_small), on(red_small, ground),
     blue(blue_small), small(blue_small), on(blue_small, table1),
     green(green_big), big(green_big), on(green_big, ground),
     red(ball1), small(ball1), on(ball1, table1),
     hand_empty

operator GO_TO(o: object)
  pre not near(o)
  add near(o)

operator SEARCH(o: object)
  pre near(o)
  add located(o)

operator MOVE_HAND_TO(o: object)
  pre near(o), located(o), hand_empty
  add hand_at(o)

operator CLOSE_FINGERS(o: object)
  pre hand_at(o), hand_empty
  add grasped(o)
  del hand_empty

operator MOVE_HAND_UP(o: object)
  pre grasped(o)
  add lifted(o)

operator STOW(o: object)  # put the lifted object into the robot's basket: the hand is free again
  pre grasped(o), lifted(o)
  add stowed(o), hand_empty
  del grasped(o), hand_at(o)

task pick_up(o: object)
task grasp(o: object)
task fetch(o: object)

method m_pickup = pick_up(o):
  move_to: GO_TO(o), search: SEARCH(o), grasp: grasp(o), lift_up: MOVE_HAND_UP(o)
  order move_to < grasp, search < grasp, grasp < lift_up

# One hand holds one block: "pick up A and B" has no plan, "fetch A and B" stows each in the basket.
method m_fetch = fetch(o):
  take: pick_up(o), stow: STOW(o)
  order take < stow

method m_grasp = grasp(o):
  reach_out: MOVE_HAND_TO(o), close_fingers: CLOSE_FINGERS(o)
  order reach_out < close_fingers

categories S, NP, N

# Adjectives put their predicate first and prepositional phrases theirs last, so "the big red block" is
# and(big, red, block) however the words group; "and"/"then"/","/";" are associative, so a chain of them
# has one reading.
lexicon
  "robot"         : S/S  := \s. s
  "pick up"       : S/NP := \x. pick_up(x)
  "move to"       : S/NP := \x. GO_TO(x)
  "search"        : S/NP := \x. SEARCH(x)
  "reach out to"  : S/NP := \x. MOVE_HAND_TO(x)
  "grasp"         : S/NP := \x. grasp(x)
  "close fingers" : S    := CLOSE_FINGERS
  "lift up"       : S/NP := \x. MOVE_HAND_UP(x)
  "stow"          : S/NP := \x. STOW(x)
  "fetch"         : S/NP := \x. fetch(x)

  "the"    : NP/N       := \p. the(p)
  "a"      : NP/N       := \p. a(p)
  "it"     : NP         := it
  "block"  : N          := block
  "ball"   : N          := ball
  "table"  : N          := table
  "ground" : N          := ground
  "red"    : N/N        := \p. and(red, p)
  "blue"   : N/N        := \p. and(blue, p)
  "green"  : N/N        := \p. and(green, p)
  "big"    : N/N        := \p. and(big, p)
  "small"  : N/N        := \p. and(small, p)
  "from"   : (NP\NP)/NP := \l. \x. from(x, l)
  "on"     : (NP\NP)/NP := \l. \x. on(x, l)

  "and"  : (NP\NP)/NP := \y. \x. and(x, y)
  "and"  : (S\S)/S    := \b. \a. and(a, b)
  "then" : (S\S)/S    := \b. \a. seq(a, b)
  ","    : (S\S)/S    := \b. \a. seq(a, b)
  ";"    : (S\S)/S    := \b. \a. seq(a, b)

affordance block: MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP
