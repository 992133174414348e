"""The four-room world, the bottom layer: it imports nothing of curgen above it.

    gridworld.py   the layout, the 9900 target tasks, the 9 source tasks, room pairs, the extrapolation split
    symmetry.py    the square's 8 symmetries, once: cells, rooms, moves, curriculum tasks, target tasks, Q-tables
    student.py     the Sarsa(lambda) student, a numba kernel that trains on a task until Eq. 2 holds
    reference.py   its plain-Python oracle
    fourrooms.py   one task as a Gymnasium env, for a student of your own
    rng.py         the range of the student's (numba's) seeds
"""
