#pragma once
/// @file The controllers a scenario can name: `[controller] kind = "<name>"` with its numeric
/// parameters under `[controller.params]` (docs/scenario.md; docs/architecture.md, "Extending
/// awquad"). "awc", the paper's controller (AwcController), is registered from the start and
/// is the default; its settings are the [controller] and [gains] keys, it has no params.
#include <functional>
#include <memory>

#include "awquad/control/awc_controller.hpp"
#include "awquad/control/controller.hpp"
#include "awquad/math/params.hpp"
#include "awquad/math/registry.hpp"

namespace awquad::control {

/// The scenario name of the paper's controller, the default kind.
inline constexpr const char* kPaperControllerKind = "awc";

/// What a factory is given besides the context.
struct ControllerSettings {
  const ControllerConfig& awc;  ///< the scenario's [controller] and [gains] (the paper's settings)
  const PartParams& params;         ///< [controller.params] resolved against the entry's schema
};

/// Builds one controller for one case (called when a ClosedLoop is built, never per step).
using ControllerFactory =
    std::function<std::unique_ptr<Controller>(const ControllerContext&, const ControllerSettings&)>;
using ControllerRegistry = Registry<ControllerFactory>;

/// The process-wide registry of controllers ("awc" already in it).
ControllerRegistry& controller_registry();

/// Registers a controller under `name` (a safe name) with its parameter schema.
/// Throws InputError if the name is taken or not safe.
void register_controller(std::string name, std::string doc, PartSchema params,
                         ControllerFactory make);

}  // namespace awquad::control
