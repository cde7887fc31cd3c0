// Internal: the reduced (Schur) band linear solver of CVODE's Newton systems for second-order
// ODEs (integrators/cvode.cpp). Not installed.
#pragma once
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include "ode.hpp"

namespace flexdyn {
namespace detail {

/// A SUNLinearSolver for CVODE's Newton matrix I - gamma J of an ODE whose positions and rates
/// are paired (Ode::positions, Ode::rates): the rates' half-size system, factored by SUNDIALS'
/// band LU (dense LU below 97 unknowns). nullptr when SUNDIALS cannot allocate it.
SUNLinearSolver make_schur_solver(const Ode& ode, SUNContext ctx);

}  // namespace detail
}  // namespace flexdyn
