#pragma once
// Umbrella header of the resolved-rate controller.
#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/controller/settings.hpp"
