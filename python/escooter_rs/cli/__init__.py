"""The ``escooter`` command line: :mod:`.main` assembles one module per command; shared options in :mod:`.options`."""
