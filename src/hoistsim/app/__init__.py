"""The shells: case files, the command line, plots, reports, sweeps and output files."""
