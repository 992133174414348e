"""What the report and the figures compute from the results: statistics on arrays (`stats`), the rules that pick
the rows they are taken on (`selection`), the search study's limits (`limits`) and what curricula are made of
(`composition`)."""
