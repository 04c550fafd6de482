# "Put the block on the table": the domain that docs/tutorial.md writes from an empty file.
#
#   mgc check  grammars/put_on_table.mg
#   mgc plan   grammars/put_on_table.mg "put the block on the table"
#   mgc run    grammars/put_on_table.mg "put the block on the table"
#   mgc verify grammars/put_on_table.mg

domain put_on_table

# The world (seed 000, Section V.B): nouns of the lexicon name types; objects are their instances.
types object, block < object, location, table < location
objects block1: block; table1: table
predicates near(o: object), located(o: object), hand_empty, hand_at(o: object), grasped(o: object),
           lifted(o: object), on(o: object, l: location), on_ground(o: object)
init on_ground(block1), hand_empty

# Primitive actions: STRIPS operators whose names `mgc run` binds to motions of the arm.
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
  del on_ground(o)

operator PLACE(o: object, l: location)  # carry o above l, lower it, open the hand, move back up
  pre grasped(o), lifted(o)
  add on(o, l), hand_empty
  del grasped(o), lifted(o), hand_at(o)

# Compound tasks and their methods: labelled subtasks and a partial order.
task pick_up(o: object)
task put_on(o: object, l: location)

method m_pickup = pick_up(o):
  move_to: GO_TO(o), search: SEARCH(o), reach: MOVE_HAND_TO(o), close: CLOSE_FINGERS(o), lift: MOVE_HAND_UP(o)
  order move_to < reach, search < reach, reach < close < lift

method m_put_on = put_on(o, l):
  take: pick_up(o), place: PLACE(o, l)
  order take < place

# The operator's controlled language: phrase : CCG category := λ-term.
categories S, NP, N, PP

lexicon
  "robot"   : S/S       := \s. s
  "pick up" : S/NP      := \x. pick_up(x)
  "put"     : (S/PP)/NP := \x. \l. put_on(x, l)
  "on"      : PP/NP     := \l. l
  "the"     : NP/N      := \p. the(p)
  "block"   : N         := block
  "table"   : N         := table
  "then"    : (S\S)/S   := \b. \a. seq(a, b)

# What a block affords (Section V.D), and claims that `mgc verify` proves.
affordance block: MOVE_HAND_TO, CLOSE_FINGERS, MOVE_HAND_UP, PLACE

check [put_on(block1, table1)] on(block1, table1) and hand_empty
check <put_on(block1, table1)> on(block1, table1)
