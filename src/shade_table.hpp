// Private: polar-table, the lighting evaluated once per polar code pair
// (src/shade_table.cpp). shade.cpp calls these from plan_shade,
// prepare_shade and PreparedShade's renders.
#pragma once

#include <memory>

#include "shade_internal.hpp"

namespace bumpkit::detail {

/// The map made ready for polar-table: per texel a code-pair index (exact
/// table) or grid coordinates (interpolated table), the output-to-texel
/// mapping, and the set of code pairs the map uses.
struct TableMap;

/// Checks that the scene is table-able and fills the plan's table fields
/// (polar_bits, table_axis, table_interpolated, the error bounds). A scene
/// whose shading depends on more than the normal is a usage error naming why.
Status table_plan(const ShadeInputs& in, const ShadeScene& s, const ShadeOptions& o, ShadePlan& p);

/// The --explain text of a polar-table plan (after the "plan:" line).
std::string table_explain(const ShadePlan& p);

/// Converts the map (a normal map first to table_bits polar codes).
Result<std::shared_ptr<const TableMap>> table_prepare(const ShadeInputs& in, const ShadeSetup& s,
                                                      const ShadeOptions& o);

/// Builds the table (threaded) and renders linear RGB[A] by lookups.
Status table_render(const ShadeSetup& s, const MapData& aux, const TableMap& m,
                    const ShadeOptions& o, Image& out);

/// True when the table can hold display values (exact table, no albedo, no gloss).
bool table_display_direct(const ShadePlan& p, const MapData& aux) noexcept;

/// Builds the table of display samples (each used entry converted once) and
/// writes the pixels from it. Only when table_display_direct.
Status table_render_display(const ShadeSetup& s, const TableMap& m, const ShadeOptions& o,
                            const ColorConfig& color, const std::string& colorspace, PixelType type,
                            PixelBuffer& out);

/// Bound of the bilinear table's error (levels of linear x255) for a grid of
/// `axis` nodes per angle axis, b over pi (half) or 2 pi (periodic).
double table_bound_levels(const ShadeScene& s, const std::vector<Vec3>& light_dirs, int axis,
                          bool periodic_b);

/// Lipschitz bound of the error from storing a normal as `bits` polar codes
/// (levels of linear x255), b over the full circle (the worse range).
double storage_bound_levels(const ShadeScene& s, const std::vector<Vec3>& light_dirs, int bits);

}  // namespace bumpkit::detail
