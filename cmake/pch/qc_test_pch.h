// Precompiled header of the test executables (build time only): the library one plus GoogleTest.
#pragma once

#include "cmake/pch/qc_pch.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
