// The solver's class templates for double (ib_solver.hpp: FF_SOLVER_CLASSES).
#include "solver/ranks/ib_solver.hpp"

namespace ff {
FF_SOLVER_CLASSES(template class, double)
}  // namespace ff
