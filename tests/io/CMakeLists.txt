# tests/io/: the base library nsr_io, one executable per tests/io/*_test.cpp (mirroring io/).
file(GLOB NSR_IO_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
foreach(source IN LISTS NSR_IO_TESTS)
  get_filename_component(name "${source}" NAME_WE)
  nsr_add_test(io_${name} "${source}")
  target_link_libraries(io_${name} PRIVATE nsr_io GTest::gmock)
endforeach()
