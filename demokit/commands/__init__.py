"""Built-in subcommands: every module here is one ``demokit`` subcommand (see ``demokit.cli``)."""
