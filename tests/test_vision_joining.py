"""The order of connections confirmed in the same frame (`vision.pipeline.Processor._joining_order`)."""
from __future__ import annotations

from vision.pipeline import Processor


def _processor(stable=(), arrived=None) -> Processor:
    p = Processor.__new__(Processor)
    p.stable, p.arrived = set(stable), dict(arrived or {})
    return p


def test_two_screws_into_one_bar_come_in_the_order_they_were_put_in():
    """Two screws in one bar, confirmed together (the first one seen only now and then while the hand worked
    over it, a held-out magenta table at 1.18 m): the screw that has lain in its hole longest is the first
    connection, whatever the tracks' numbers; they were ordered by track number, and the first screw
    then took the second one's place in the string."""
    p = _processor(arrived={1: 9, 5: 33, 6: 20})             # bar 1 at frame 9, screw 6 at 20, screw 5 at 33
    assert p._joining_order([(5, 1, 1), (6, 1, 0)]) == [(6, 1, 0), (5, 1, 1)]
    p = _processor(arrived={1: 9, 5: 20, 6: 33})
    assert p._joining_order([(5, 1, 1), (6, 1, 0)]) == [(5, 1, 1), (6, 1, 0)]


def test_the_bar_that_lay_longest_still_decides_before_the_screws():
    """Into two bars: the bar lying there longer comes first even when the other bar's screw came earlier."""
    p = _processor(arrived={0: 20, 6: 6, 7: 2, 8: 25})
    assert p._joining_order([(7, 0, 0), (8, 6, 1)]) == [(8, 6, 1), (7, 0, 0)]


def test_a_connection_that_joins_the_assembly_comes_first():
    p = _processor(stable={(0, 5, 0)}, arrived={5: 1, 6: 0, 7: 30, 1: 2, 2: 40})
    assert p._joining_order([(2, 7, 1), (1, 6, 0), (2, 5, 2)]) == [(2, 5, 2), (2, 7, 1), (1, 6, 0)]
