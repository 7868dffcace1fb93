# control: core's navigation controller as a sim::Controller, and the C text
# of the pipeline stages in front of it. The one module that knows both core
# and sim, so that neither of them needs the other.
flctune_module(NAME control DEPS flctune::core flctune::sim)
