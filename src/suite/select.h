// Choosing what to play from a suite without training it: the cell whose world is played
// (`forage simulate`, the Python environment) and a config with keys overridden, checked
// by the same loader as a suite file.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "suite/loader.h"

namespace forage {

// The cell named `name`; with an empty name the first cell, when every cell plays the
// same world ([env] and [reward] equal). Throws SuiteError (key "cell") naming the cells.
const Cell& WorldCell(const Suite& suite, const std::string& name);

// `base` with each ("table.key", TOML value) of `overrides` set, validated by the loader
// as if the keys were in a suite file: an unknown key or a bad value is a SuiteError
// naming `label` and the key.
Config WithOverrides(const Config& base,
                     const std::vector<std::pair<std::string, std::string>>& overrides,
                     const std::string& label);

}  // namespace forage
