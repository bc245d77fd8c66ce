// `dem models`: what a config can name, from the registries (contact laws by
// kind, and the loadings): the source of the lists in the docs and schema.
#pragma once

namespace qs {

int models_command(bool json);

}  // namespace qs
