empcc_layer(reference
  SOURCES reference_qp.cpp
  DEPS empcc_numerics
  PRIVATE_DEPS CGAL::CGAL)
