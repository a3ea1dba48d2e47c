// The engine's working system and its time step (working_set.hpp, integrator.hpp) for callers
// that use both.
#pragma once
#include "common/dem/integrator.hpp"
#include "common/dem/working_set.hpp"
