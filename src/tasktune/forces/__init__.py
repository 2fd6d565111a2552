"""Force recordings: grids of wrist force histories, their HDF5 files and their interpolation."""
