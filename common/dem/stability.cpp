// (stability.hpp is header-only; this unit keeps sj_dem non-empty while the engine grows.)
#include "common/dem/stability.hpp"
