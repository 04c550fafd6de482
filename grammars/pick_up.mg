# The worked example of seed 000 ("A Unified Linguistic Formalism for Teleoperation of Semi-Autonomous
# Robot"): "Robot pick up the wooden block from the ground".
#
#   mgc check grammars/pick_up.mg
#   mgc parse grammars/pick_up.mg "robot pick up the wooden block from the ground"
#   mgc plan  grammars/pick_up.mg --task 'pick_up(block1)'
#   mgc recognize grammars/pick_up.mg GO_TO SEARCH MOVE_HAND_TO CLOSE_FINGERS

domain pick_up

# Nouns of the lexicon name types; the objects of the scene are their instances.
types object, block < object, location
objects block1: block; ground: location

predicates near(o: object), located(o: object), hand_empty, hand_at(o: object), grasped(o: object),
           lifted(o: object), on(o: object, l: location), wooden(o: object)

init on(block1, ground), wooden(block1), hand_empty

# ---------------------------------------------------------------------------------------------------------
# The primitive tasks O of Section III.A as STRIPS operators (Definition 1).

operator GO_TO(o: object)  # move the robot to near the object
  pre not near(o)
  add near(o)

operator SEARCH(o: object)  # search the grasp point (from anywhere: GO_TO and SEARCH are unordered, Section V)
  add located(o)

operator MOVE_HAND_TO(o: object)  # reach out: move the (right) hand to the object
  pre near(o), located(o), hand_empty
  add hand_at(o)

operator CLOSE_FINGERS(o: object)
  pre hand_at(o), hand_empty
  add grasped(o)
  del hand_empty

operator MOVE_HAND_UP(o: object)  # lift up: on the ground ⊸ in the air (Section V.D)
  pre grasped(o)
  add lifted(o)
  del on(o, ground)

# ---------------------------------------------------------------------------------------------------------
# Compound tasks C = {Pick up, Grasp} and their methods (Section V.B, Definitions 2–4). Labels are the
# seed's task symbols T; `order` is the partial order ≺ of each method's task network.

task pick_up(o: object)
task grasp(o: object)

method m_pickup = pick_up(o):
  move_to: GO_TO(o), search: SEARCH(o), grasp: grasp(o), lift_up: MOVE_HAND_UP(o)
  order move_to < grasp, search < grasp, grasp < lift_up

# Sub-sentence #1 "Robot move to near the block (if necessary)": when the robot is already near the
# block, pick-up skips the move.
method m_pickup_near = pick_up(o) pre near(o):
  search: SEARCH(o), grasp: grasp(o), lift_up: MOVE_HAND_UP(o)
  order search < grasp < lift_up

method m_grasp = grasp(o):
  reach_out: MOVE_HAND_TO(o), close_fingers: CLOSE_FINGERS(o)
  order reach_out < close_fingers

# ---------------------------------------------------------------------------------------------------------
# The operator's controlled language (Section IV, Table I). Built-in constants: seq, and, the, from…
# (docs/language.md lists them).

categories S, NP, N, PP

lexicon
  # Table I
  "move to"       : S/NP     := \x. GO_TO(x)
  "search"        : S/NP     := \x. SEARCH(x)
  "reach out"     : S/PP     := \x. MOVE_HAND_TO(x)
  "close fingers" : S        := CLOSE_FINGERS  # Table I: λx.x@CLOSE_FINGERS; the object is implied
  "lift up"       : S/NP     := \x. MOVE_HAND_UP(x)
  "the block"     : S\(S/NP) := \x. x @ the(block)  # Table I: λx.x@block, the type-raised noun phrase

  # Level 0: "robot pick up the wooden block from the ground"
  "robot"   : S/S        := \s. s
  "pick up" : S/NP       := \x. pick_up(x)
  "the"     : NP/N       := \p. the(p)
  "wooden"  : N/N        := \p. and(p, wooden)
  "block"   : N          := block
  "ground"  : N          := ground
  "from"    : (NP\NP)/NP := \l. \x. from(x, l)

  # Levels 1 and 2 (Section III.A): "move to the block then search the block then grasp the block then
  # lift up the block", "… then reach out to the block then close fingers then …"
  "grasp"        : S/NP    := \x. grasp(x)
  "then"         : (S\S)/S := \b. \a. seq(a, b)
  "to"           : PP/NP   := \x. x
  "move to near" : S/NP    := \x. GO_TO(x)
  "move hand to" : S/NP    := \x. MOVE_HAND_TO(x)

  # The sub-sentences of Section III.A: "Robot move to near the block. Then, robot search the grasp point.
  # Then, robot grasp the block. Then, robot lift up the block." and "Robot move (right) hand to the block.
  # Then, robot close fingers." ("." and the parentheses are ignored; "," after "then" is a pause.)
  ","                  : S/S      := \s. s
  "the grasp point"    : S\(S/NP) := \x. x @ the(block)  # the block's grasp point: SEARCH looks on the block
  "move right hand to" : S/NP     := \x. MOVE_HAND_TO(x)

# ---------------------------------------------------------------------------------------------------------
# Plan recognition (Section V.A): the robot parses the primitive actions it observes. Parameters keep
# goals on different objects apart.

recognize
  GO_TO(o)         : MoveTo(o)
  SEARCH(o)        : Search(o)
  MOVE_HAND_TO(o)  : PreGrasp(o) \ {MoveTo(o), Search(o)}
  CLOSE_FINGERS(o) : Grasp(o) \ PreGrasp(o)
  MOVE_HAND_UP(o)  : PickUp(o) \ Grasp(o)
  goals PickUp

# Section V.D: affordances(block) = {reach out, close fingers, lift up}.
affordance block: MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP

# Dynamic-logic claims (Section V.C), evaluated by `mgc verify`: every plan for pick_up(block1) ends with
# the block grasped and off the ground; some plan lifts it.
check [pick_up(block1)] grasped(block1) and not on(block1, ground)
check <pick_up(block1)> lifted(block1)
