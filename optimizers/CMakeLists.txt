# optimizers: problem interface, GA, PSO, CMA-ES, NLopt refinement, batch evaluation, checkpoints.
# Knows vectors and fitness, never robots: it depends on no other module of ours but base.
set(optimizer_public_deps flctune::base OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
if(FLCTUNE_HAVE_MPI)
  set(optimizer_private_deps MPI::MPI_CXX)  # only communicator.cpp includes mpi.h
endif()
flctune_module(NAME optimizers DEPS ${optimizer_public_deps} PRIVATE_DEPS NLopt::nlopt Eigen3::Eigen ${optimizer_private_deps})
