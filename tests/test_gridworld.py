"""The four-room layout, the task sets and the source tasks, against counts and distances by hand."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from curgen.world import gridworld as gw


def shortest_path(successors: np.ndarray, start: int, terminal: np.ndarray) -> int:
    """Breadth-first distance from start to the nearest terminal cell under the given dynamics."""
    seen, frontier = {start: 0}, deque([start])
    while frontier:
        c = frontier.popleft()
        if terminal[c]:
            return seen[c]
        for n in successors[c]:
            if int(n) not in seen:
                seen[int(n)] = seen[c] + 1
                frontier.append(int(n))
    return -1


def test_counts_and_ids():
    assert gw.N_CELLS == 100
    assert gw.TASKS.shape == (9900, 2)
    assert (gw.TASKS[:, 0] != gw.TASKS[:, 1]).all()
    assert len({tuple(t) for t in gw.TASKS}) == 9900
    for i in (0, 1, 98, 99, 5000, 9899):
        assert gw.task_id(*map(int, gw.TASKS[i])) == i


def test_rooms_are_quadrants():
    assert [int((gw.ROOM_OF == r).sum()) for r in range(4)] == [25, 25, 25, 25]
    assert gw.room_of(gw.cell(4, 4)) == 0 and gw.room_of(gw.cell(5, 4)) == 1
    assert gw.room_of(gw.cell(4, 5)) == 2 and gw.room_of(gw.cell(5, 5)) == 3


def test_split():
    train, test = gw.split()
    assert len(test) == 625 and len(train) == 9275
    assert not set(train) & set(test)
    assert all(gw.room_of(int(gw.TASKS[i, 0])) == 0 and gw.room_of(int(gw.TASKS[i, 1])) == 3 for i in test)


def test_relation_counts():
    rel = [gw.relation(int(s), int(g)) for s, g in gw.TASKS]
    assert rel.count("same") == 4 * 25 * 24
    assert rel.count("adjacent") == 8 * 25 * 25
    assert rel.count("diagonal") == 4 * 25 * 25


def test_doors_in_the_middle_of_each_shared_edge():
    crossings = set()
    for c in range(100):
        for n in gw.SUCCESSORS[c]:
            if gw.ROOM_OF[int(n)] != gw.ROOM_OF[c]:
                crossings.add(frozenset((gw.coords(c), gw.coords(int(n)))))
    assert crossings == {
        frozenset(((4, 2), (5, 2))), frozenset(((4, 7), (5, 7))),
        frozenset(((2, 4), (2, 5))), frozenset(((7, 4), (7, 5))),
    }


def test_every_wall_and_the_border_block():
    for c in range(100):
        x, y = gw.coords(c)
        for a, (dx, dy) in enumerate(gw.MOVES):
            nx, ny = x + dx, y + dy
            n = int(gw.SUCCESSORS[c, a])
            if not (0 <= nx < 10 and 0 <= ny < 10):
                assert n == c
            elif gw.ROOM_OF[gw.cell(nx, ny)] == gw.ROOM_OF[c]:
                assert n == gw.cell(nx, ny)
            else:
                assert n in (c, gw.cell(nx, ny))


def test_every_target_converges_within_its_delta():
    """The paper's deltas require doors in the middle: the detour never exceeds delta (max 4 and 8)."""
    worst = {"same": 0, "adjacent": 0, "diagonal": 0}
    for s, g in gw.TASKS[::7]:
        task = gw.target_task(int(s), int(g))
        detour = shortest_path(gw.SUCCESSORS, int(s), task.terminal) - gw.manhattan(int(s), int(g))
        rel = gw.relation(int(s), int(g))
        assert detour <= task.delta
        worst[rel] = max(worst[rel], detour)
    assert worst == {"same": 0, "adjacent": 4, "diagonal": 8}


@pytest.mark.parametrize("index", range(8))
def test_static_source_blocks_all_corridors_but_its_own(index):
    room, other = gw.STATIC_SOURCES[index]
    task = gw.static_source(index)
    assert sorted(task.starts) == sorted(gw.room_cells(room))
    assert task.terminal.sum() == 25 and task.terminal[gw.room_cells(other)].all()
    assert task.delta == 5
    open_crossings = {(c, int(n)) for c in range(100) for n in task.successors[c]
                      if gw.ROOM_OF[int(n)] != gw.ROOM_OF[c]}
    far = gw.door_cell(room, other)
    near = gw.door_cell(other, room)
    assert open_crossings == {(near, far), (far, near)}
    for start in task.starts:
        assert task.reference[start] == gw.manhattan(int(start), far)
        assert shortest_path(task.successors, int(start), task.terminal) == task.reference[start]


def test_static_sources_cover_each_room_and_adjacent_room_once():
    assert len(set(gw.STATIC_SOURCES)) == 8
    assert all(frozenset(p) in gw.ADJACENT for p in gw.STATIC_SOURCES)
    assert gw.static_source(0).name == "S(TL>TR)"


def test_dynamic_source():
    goal = gw.cell(7, 8)
    task = gw.dynamic_source(goal)
    assert task.delta == 0 and task.name == "D"
    assert len(task.starts) == 24 and goal not in task.starts
    assert all(gw.ROOM_OF[int(c)] == 3 for c in task.starts)
    assert np.flatnonzero(task.terminal).tolist() == [goal]
    assert all(gw.ROOM_OF[int(n)] == gw.ROOM_OF[c] for c in range(100) for n in task.successors[c])
    for start in task.starts:
        assert shortest_path(task.successors, int(start), task.terminal) == task.reference[start]


def test_target_task():
    task = gw.target_task(gw.cell(0, 0), gw.cell(9, 9))
    assert task.delta == 10 and task.reference[gw.cell(0, 0)] == 18
    assert gw.target_task(0, 1).delta == 0 and gw.target_task(0, 5).delta == 5


@pytest.mark.parametrize(("call", "message"), [
    (lambda: gw.target_task(3, 3), "start == goal"),
    (lambda: gw.target_task(0, 100), "out of range"),
    (lambda: gw.target_task(-1, 4), "out of range"),
    (lambda: gw.cell(10, 0), "out of range"),
    (lambda: gw.static_source(8), r"static source = 8 is not allowed: it must be an integer in 0\.\.7"),
    (lambda: gw.door_cell(0, 3), "not adjacent"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_room_pairs_and_their_populations():
    assert len(gw.ROOM_PAIRS) == 16 and gw.pair_name(gw.TEST_PAIR) == "TL>BR"
    assert {gw.pair_population(p) for p in gw.ROOM_PAIRS if p[0] == p[1]} == {25 * 24}
    assert {gw.pair_population(p) for p in gw.ROOM_PAIRS if p[0] != p[1]} == {25 * 25}
    assert sum(gw.pair_population(p) for p in gw.ROOM_PAIRS) == len(gw.TASKS)
    assert list(gw.pair_tasks(gw.TEST_PAIR)) == list(gw.split()[1])
