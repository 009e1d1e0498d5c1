// The sensor FMU's variable table (DESIGN §5, §11).
#pragma once

#include <freefloat/fmi/model.hpp>

#include "sensor_state.hpp"

namespace ff::sensor {

ff::fmi::ModelDescription describeSensor();

}  // namespace ff::sensor
