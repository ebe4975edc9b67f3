empcc_layer(numerics
  SOURCES lp_dense.cpp lp_glpk.cpp lp_vertex.cpp lp_cgal.cpp polytope.cpp hyperplane.cpp dual_qp.cpp
  DEPS empcc_core
  PRIVATE_DEPS CGAL::CGAL Boost::boost glpk)
