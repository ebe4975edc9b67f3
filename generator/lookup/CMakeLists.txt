empcc_layer(lookup
  SOURCES lattice.cpp merge.cpp symmetry.cpp tree.cpp tree_cells.cpp tree_leaf.cpp tree_split.cpp
  DEPS empcc_engine)
