"""The square's symmetries (`curgen.world.symmetry`), the one implementation the search and the teachers use,
checked by brute force: every cell, room, student move, curriculum task and target task of the world maps onto its
image, the maps form the group D4, and the teachers' canonical frame is built on them."""

from __future__ import annotations

import numpy as np
import pytest

from curgen.teachers import frame
from curgen.teachers.fixed import natural_actions
from curgen.world import gridworld as gw
from curgen.world import symmetry as sy
from curgen.world.gridworld import ROOM_PAIRS, TEST_PAIR, room_path

G = range(sy.N_SYMMETRIES)


def rotate_by_geometry(g: int, x: int, y: int) -> tuple[int, int]:
    """The image of cell (x, y) computed independently of the module: the symmetry's matrix, written out by name,
    applied to the cell's centre measured from the grid's centre."""
    matrix = {"identity": ((1, 0), (0, 1)), "rotate-90": ((0, -1), (1, 0)), "rotate-180": ((-1, 0), (0, -1)),
              "rotate-270": ((0, 1), (-1, 0)), "mirror-x": ((-1, 0), (0, 1)), "mirror-y": ((1, 0), (0, -1)),
              "transpose": ((0, 1), (1, 0)), "anti-transpose": ((0, -1), (-1, 0))}[sy.NAMES[g]]
    u, v = 2 * x - 9, 2 * y - 9
    (a, b), (c, d) = matrix
    return (a * u + b * v + 9) // 2, (c * u + d * v + 9) // 2


@pytest.mark.parametrize("g", G)
def test_every_cell_maps_as_its_geometry_says(g):
    for c in range(gw.N_CELLS):
        assert gw.coords(sy.map_cell(g, c)) == rotate_by_geometry(g, *gw.coords(c))
        assert sy.map_room(g, gw.room_of(c)) == gw.room_of(sy.map_cell(g, c))
    assert sorted(sy.CELL_MAP[g]) == list(range(gw.N_CELLS))
    assert sorted(sy.ROOM_MAP[g]) == [0, 1, 2, 3]


@pytest.mark.parametrize("g", G)
def test_every_move_and_wall_maps_onto_its_image(g):
    for c in range(gw.N_CELLS):
        for a in range(gw.N_MOVES):
            assert sy.map_cell(g, int(gw.SUCCESSORS[c, a])) == gw.SUCCESSORS[sy.map_cell(g, c), sy.map_move(g, a)]


@pytest.mark.parametrize("g", G)
def test_every_source_task_maps_onto_its_image(g):
    for action in range(len(gw.STATIC_SOURCES)):
        task, image = gw.static_source(action), gw.static_source(sy.map_action(g, action))
        room, other = gw.STATIC_SOURCES[action]
        assert gw.STATIC_SOURCES[sy.map_action(g, action)] == (sy.map_room(g, room), sy.map_room(g, other))
        assert_task_maps(g, task, image)
    for goal in range(gw.N_CELLS):
        assert_task_maps(g, gw.dynamic_source(goal), gw.dynamic_source(sy.map_cell(g, goal)))
    assert sy.map_action(g, gw.DYNAMIC) == gw.DYNAMIC and sy.map_action(g, gw.TARGET) == gw.TARGET


@pytest.mark.parametrize("g", G)
def test_every_target_task_maps_onto_its_image(g):
    images = sy.TASK_MAP[g]
    assert (gw.TASKS[images] == sy.CELL_MAP[g][gw.TASKS]).all()
    assert sorted(images) == list(range(len(gw.TASKS)))
    for task in range(len(gw.TASKS)):
        (start, goal), (image_start, image_goal) = gw.TASKS[task], gw.TASKS[sy.map_task(g, task)]
        assert_task_maps(g, gw.target_task(int(start), int(goal)), gw.target_task(int(image_start), int(image_goal)))


def assert_task_maps(g: int, task: gw.Task, image: gw.Task) -> None:
    cells = sy.CELL_MAP[g]
    # entry (c, a): the image of c's successor under move a, against the image cell's successor under a's image
    assert (cells[task.successors] == image.successors[cells][:, sy.MOVE_MAP[g]]).all()
    assert (image.terminal[cells] == task.terminal).all()
    assert (image.reference[cells] == task.reference).all()
    assert sorted(cells[task.starts]) == sorted(image.starts.tolist())
    assert image.delta == task.delta


def test_the_maps_form_the_dihedral_group():
    assert len({tuple(sy.CELL_MAP[g]) for g in G}) == 8
    for g in G:
        assert (sy.CELL_MAP[sy.INVERSE[g]][sy.CELL_MAP[g]] == np.arange(gw.N_CELLS)).all()
        for h in G:  # closed under composition
            assert any((sy.CELL_MAP[h][sy.CELL_MAP[g]] == sy.CELL_MAP[k]).all() for k in G)
        assert (sy.INVERSE_ACTION_MAP[g][sy.ACTION_MAP[g]] == np.arange(gw.N_TASK_KINDS)).all()


def test_q_permutation_reads_a_table_in_the_frame():
    q = np.arange(gw.N_CELLS * gw.N_MOVES, dtype=np.float64)
    for g in G:
        seen = q[sy.Q_PERMUTATION[g]]
        for c in range(gw.N_CELLS):
            for a in range(gw.N_MOVES):
                assert seen[sy.map_cell(g, c) * gw.N_MOVES + sy.map_move(g, a)] == q[c * gw.N_MOVES + a]


def test_natural_curricula_map_onto_natural_curricula_where_the_path_is_unique():
    for g in G:
        for pair in ROOM_PAIRS:
            task = int(gw.pair_tasks(pair)[0])
            image = sy.map_curriculum(g, tuple(natural_actions(task)))
            if gw.pair_relation(pair) != "diagonal":
                assert image == tuple(natural_actions(sy.map_task(g, task)))
                continue
            # two shortest room paths: natural_actions breaks the tie, a symmetry need not
            a, b = sy.map_room(g, pair[0]), sy.map_room(g, pair[1])
            paths = [room_path(a, b), [a, a ^ 2, b]]
            assert list(image[:2]) in [[gw.STATIC_SOURCES.index((p[0], p[1])), gw.STATIC_SOURCES.index((p[1], p[2]))]
                                       for p in paths]


def test_two_symmetries_take_each_diagonal_pair_to_the_test_pair():
    for pair in ROOM_PAIRS:
        found = sy.between(pair, TEST_PAIR)
        assert len(found) == (2 if gw.pair_relation(pair) == "diagonal" else 0)
        assert all((sy.map_room(g, pair[0]), sy.map_room(g, pair[1])) == TEST_PAIR for g in found)
    assert [sy.NAMES[g] for g in sy.between(TEST_PAIR, TEST_PAIR)] == ["identity", "transpose"]


def test_the_teachers_frame_is_built_on_these_maps():
    for name in ("CELL_MAP", "ROOM_MAP", "ACTION_MAP", "INVERSE_ACTION_MAP", "Q_PERMUTATION"):
        assert getattr(frame, name) is getattr(sy, name)
    for task in range(len(gw.TASKS)):
        g = frame.frame_of(task)
        assert frame.canonical_cells(task) == tuple(int(c) for c in gw.TASKS[sy.map_task(g, task)])
