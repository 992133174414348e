"""What is computed: the experiments (`experiments`, with `EXPERIMENTS`, the registry declaring each once) and
the search for the best short curricula (`search`). A study computes rows; it names no figure and no report
block."""
