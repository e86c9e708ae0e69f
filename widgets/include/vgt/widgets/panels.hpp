#pragma once
// All the console's docks, toolbar and status bar, for a window that shows them together.
// Each has its own header; include only the one you use.

#include "vgt/widgets/charts_panel.hpp"
#include "vgt/widgets/console_hub.hpp"
#include "vgt/widgets/console_status.hpp"
#include "vgt/widgets/console_toolbar.hpp"
#include "vgt/widgets/event_log_panel.hpp"
#include "vgt/widgets/jog_panel.hpp"
#include "vgt/widgets/readouts_panel.hpp"
#include "vgt/widgets/waypoints_panel.hpp"
