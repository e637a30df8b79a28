#pragma once
// Umbrella header of the DEM engine.
#include "lode/dem/cell.hpp"
#include "lode/dem/contact.hpp"
#include "lode/dem/lammps_data.hpp"
#include "lode/dem/particles.hpp"
#include "lode/dem/rng.hpp"
#include "lode/dem/stress.hpp"
#include "lode/dem/system.hpp"
