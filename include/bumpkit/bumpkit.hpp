// bumpkit: umbrella header of the public library API.
#pragma once

#include "bumpkit/color.hpp"
#include "bumpkit/conventions.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/height_to_normal.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/io.hpp"
#include "bumpkit/lut.hpp"
#include "bumpkit/normal_codec.hpp"
#include "bumpkit/parse.hpp"
#include "bumpkit/polar.hpp"
#include "bumpkit/polar_transform.hpp"
#include "bumpkit/shade.hpp"
#include "bumpkit/status.hpp"
#include "bumpkit/synth.hpp"
#include "bumpkit/version.hpp"
