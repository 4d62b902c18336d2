#pragma once
// The BVH recipe's options (--builder, its knobs, --hybrid, --optimize, --treelets, --leaves):
// one group that every command building a BVH accepts, parsed into an agglo::BvhRecipe.

#include "cli.hpp"

#include <agglo/runtime/bvh_recipe.hpp>

#include <span>
#include <string>
#include <string_view>

namespace agglo::app {

/// The options of the recipe group, in the order the help lists them.
[[nodiscard]] std::span<const cli::OptionSpec> recipe_options();

/// The option that sets a recipe field, as the errors name it ("--radius", "--hybrid S").
[[nodiscard]] std::string_view recipe_option(RecipeField field);

/// The recipe the options of `arguments` ask for, each value checked (cli::positive_int and
/// friends), then the whole recipe (agglo::validate, naming the options).
[[nodiscard]] BvhRecipe parse_recipe(const cli::Arguments& arguments);

/// The builder's knobs as `arguments` give them (--radius, --delta, --epsilon, --checks), each
/// value checked; not yet against the builder (validate_knobs).
[[nodiscard]] BuilderKnobs parse_knobs(const cli::Arguments& arguments);

/// An approximate builder's knobs as the outputs write them ("r=16", "d=20 e=0.1", "c=32"); empty
/// for the other builders.
[[nodiscard]] std::string knobs_text(BuilderKind builder, const ApproximateKnobs& knobs);

/// A hybrid weight as --hybrid-weight names it: "unit", "cost" or "elements".
[[nodiscard]] const char* hybrid_weight_name(HybridTopWeight weight);

/// The BVH builders as a usage text writes them: "naive|heap|local|parallel|ploc|binned-sah|median".
[[nodiscard]] inline std::string bvh_builder_choices() { return builder_names("|", BuilderNames::boxes); }

} // namespace agglo::app
