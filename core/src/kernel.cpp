#include "fsi/core/kernel.hpp"
