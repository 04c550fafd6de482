# SYNTAX TEST "source.mg" "every construct of the .mg language (docs/language.md)"

domain pick_up
# <------ keyword.declaration.mg
#      ^^^^^^^ entity.name.type.module.mg
types object, block < object   # nouns
# <----- keyword.declaration.mg
#                   ^ keyword.operator.mg
#                              ^^^^^^^ comment.line.number-sign.mg
objects block1: block; ground: location
# <------- keyword.declaration.mg
#             ^ punctuation.separator.mg
#                    ^ punctuation.separator.mg
predicates near(o: object), hand_empty
# <---------- keyword.declaration.mg
#          ^^^^ entity.name.function.call.mg
#                           ^^^^^^^^^^ variable.other.mg
init on(block1, ground), hand_empty
# <---- keyword.declaration.mg
#    ^^ entity.name.function.call.mg
operator GO_TO(o: object)
# <-------- keyword.declaration.mg
#        ^^^^^ entity.name.function.mg
  pre not near(o)
# ^^^ keyword.other.clause.mg
#     ^^^ keyword.operator.logical.mg
  add near(o)
# ^^^ keyword.other.clause.mg
  del located(o)
# ^^^ keyword.other.clause.mg
  add forall (x: object) near(x)
#     ^^^^^^ keyword.other.clause.mg
init tasks t1: pick_up(block1)
#    ^^^^^ keyword.other.clause.mg
task pick_up(o: object)
# <---- keyword.declaration.mg
#    ^^^^^^^ entity.name.function.mg
method m_pickup = pick_up(o) vars l: location pre on(o, l):
# <------ keyword.declaration.mg
#      ^^^^^^^^ entity.name.function.method.mg
#               ^ keyword.operator.assignment.mg
#                            ^^^^ keyword.other.clause.mg
#                                             ^^^ keyword.other.clause.mg
  move: GO_TO(o), take: grasp(o)
#       ^^^^^ entity.name.function.call.mg
  order move < take
# ^^^^^ keyword.other.clause.mg
#            ^ keyword.operator.mg
categories S, NP, N
# <---------- keyword.declaration.mg
raisable NP
# <-------- keyword.declaration.mg
lexicon
# <------- keyword.declaration.mg
  "pick up" : S/NP := \x. pick_up(x)
# ^^^^^^^^^ string.quoted.double.mg
#              ^ keyword.operator.slash.mg
#                  ^^ keyword.operator.definition.mg
#                     ^ storage.type.function.lambda.mg
#                      ^ variable.parameter.mg
#                       ^ punctuation.separator.lambda.mg
  "then" : (S\S)/S := λb a. seq(a, b)
#            ^ keyword.operator.slash.mg
#                     ^ storage.type.function.lambda.mg
#                      ^^^ variable.parameter.mg
  "the block" : S\(S/NP) := \x. x @ the(block)
#                                 ^ keyword.operator.mg
  "say \"hi\"" : N[pl] := block
#      ^^ constant.character.escape.mg
#                 ^ punctuation.bracket.mg
recognize
# <--------- keyword.declaration.mg
  MOVE_HAND_TO(o) : PreGrasp(o) \ {MoveTo(o), Search(o)}
#                                 ^ punctuation.bracket.mg
#                               ^ keyword.operator.slash.mg
  goals PickUp
# ^^^^^ keyword.other.clause.mg
affordance block: MOVE_HAND_TO, CLOSE_FINGERS
# <---------- keyword.declaration.mg
automaton fig8 strings
# <--------- keyword.declaration.mg
#         ^^^^ entity.name.type.module.mg
#              ^^^^^^^ keyword.other.clause.mg
  ["1.0-0→0.0-0", "1.0-0→0.1-0"]
#  ^^^^^^^^^^^^^ string.quoted.double.mg
automaton fig8_file learned from "demos/fig8.txt"
#                   ^^^^^^^ keyword.other.clause.mg
#                           ^^^^ keyword.other.clause.mg
#                                ^^^^^^^^^^^^^^^^ string.quoted.double.mg
automaton spec regex ("a" | b)* "c"? eps ∅
#              ^^^^^ keyword.other.clause.mg
#                         ^ keyword.operator.mg
#                             ^ keyword.operator.mg
#                                  ^ keyword.operator.mg
#                                    ^^^ constant.language.empty.mg
#                                        ^ constant.language.empty.mg
grammar trapezoid
# <------- keyword.declaration.mg
#       ^^^^^^^^^ entity.name.type.module.mg
  <T1> -> [t >= t0] {x_r = x_0 + 0.5*a_m*t^2; v_r = a_m*t} <T2> ;
# ^ punctuation.definition.tag.begin.mg
#  ^^ entity.name.tag.nonterminal.mg
#      ^^ keyword.operator.production.mg
#            ^^ keyword.operator.comparison.mg
#                                ^^^ constant.numeric.mg
#                                         ^ keyword.operator.mg
#                                                           ^^ entity.name.tag.nonterminal.mg
  <move(x)> -> <T1> [|x - x_r| < eps] | done ;
#  ^^^^ entity.name.tag.nonterminal.mg
#                                ^^^ variable.other.mg
#                                       ^^^^ variable.other.mg
check fig8 within spec
# <----- keyword.declaration.mg
#          ^^^^^^ variable.other.mg
check [pick_up(block1)] grasped(block1) and not on(block1, ground)
#     ^ punctuation.bracket.mg
#                                       ^^^ keyword.operator.logical.mg
#                                           ^^^ keyword.operator.logical.mg
check <pick_up(block1)> near(block1)
#      ^^^^^^^ entity.name.tag.nonterminal.mg
