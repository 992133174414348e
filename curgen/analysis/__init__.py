"""What the report and the figures compute from the results, each statistic and rule once: statistics on arrays
(`stats`), the rules that pick the rows they are taken on (`selection`), the learning curves and their bands over
seeds (`curves`), the search study's limits (`limits`), the marks, the closest teacher and the ablation's best
(`marks`), the headline's rows (`headline`), what a label says (`labels`), what curricula are made of
(`composition`), and a teacher of one's own joined to the teachers study on the same seeds, with what each
teacher is handed as its run recorded it (`added`). Nothing here writes markdown or draws: the report and the
figures do, from what these return."""
