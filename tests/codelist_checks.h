// Equality of two code lists (§8.1, §10) and of two decoded meshes (§11),
// field by field, so that a failure names the field that differs.
#ifndef ISC_TESTS_CODELIST_CHECKS_H
#define ISC_TESTS_CODELIST_CHECKS_H

#include <gtest/gtest.h>

#include "codec/codelist.h"
#include "isc/isc.h"

namespace isc::test {

inline void expect_same_code_list(const detail::CodeList& got, const detail::CodeList& want) {
  EXPECT_EQ(got.points, want.points);
  EXPECT_EQ(got.symbols, want.symbols);
  EXPECT_EQ(got.tcodes, want.tcodes);
}

inline void expect_same_mesh(const Mesh& got, const Mesh& want) {
  EXPECT_EQ(got.positions, want.positions);
  EXPECT_EQ(got.triangles, want.triangles);
}

}  // namespace isc::test

#endif
