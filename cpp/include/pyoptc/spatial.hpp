#pragma once
// The one spatial-algebra helper of the C++ core (Featherstone's notation).
#include "pyoptc/spatial/motion.hpp"
#include "pyoptc/spatial/force.hpp"
#include "pyoptc/spatial/transform.hpp"
#include "pyoptc/spatial/inertia.hpp"
