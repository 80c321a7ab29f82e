// gpiftc/gpiftc.hpp: everything.
#pragma once
#include "callback_controller.hpp"
#include "computed_torque.hpp"
#include "core.hpp"
#include "detect.hpp"
#include "expm.hpp"
#include "faults.hpp"
#include "faulty_plant.hpp"
#include "ftc.hpp"
#include "gains.hpp"
#include "gpi_controller.hpp"
#include "integrate.hpp"
#include "model/chain.hpp"
#include "model/euler_lagrange.hpp"
#include "model/pendulum.hpp"
#include "model/planar_arm.hpp"
#include "monitor.hpp"
#include "nominal_model.hpp"
#include "observer.hpp"
#include "pd_plus.hpp"
#include "prefilter.hpp"
#include "random.hpp"
#include "saturation.hpp"
#include "simulate.hpp"
// The host-side layer (threads, std::vector/std::string configurations, exceptions): the typed run
// configuration, the plant x nominal-controller dispatch and the batch. Not in -fno-exceptions builds.
#if GPIFTC_HAS_EXCEPTIONS
#include "batch.hpp"
#include "dispatch.hpp"
#include "run_batch.hpp"
#include "run_config.hpp"
#endif
