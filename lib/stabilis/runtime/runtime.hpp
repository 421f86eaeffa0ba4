// Everything a controller embeds (header-only, C++17, no heap, no exceptions, no RTTI).
#pragma once

#include "stabilis/runtime/cascade_inner_loop.hpp"
#include "stabilis/runtime/fault.hpp"
#include "stabilis/runtime/homotopy_controller.hpp"
#include "stabilis/runtime/homotopy_law.hpp"
#include "stabilis/runtime/pi_controller.hpp"
#include "stabilis/runtime/state_feedback.hpp"
