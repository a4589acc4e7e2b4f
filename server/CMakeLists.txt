# volio-render-server (spec/remote.md): the MPI program whose ranks composite
# sections of the shear-warp's intermediate image for remote clients. MPI is
# Open MPI's C interface (libopenmpi-dev); without it the server is not built.
find_package(MPI COMPONENTS C)
if(NOT MPI_C_FOUND)
  message(STATUS "MPI (libopenmpi-dev) not found: volio-render-server is not built")
  return()
endif()
add_executable(volio-render-server main.cpp mpi_cluster.cpp)
target_link_libraries(volio-render-server PRIVATE volio_render_server MPI::MPI_C volio_warnings)
# The C interface only: mpi.h in C++ would pull in the removed C++ bindings.
target_compile_definitions(volio-render-server PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
target_compile_options(volio-render-server PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)
install(TARGETS volio-render-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
