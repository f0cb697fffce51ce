"""Studies that use the library: the main job (:mod:`.study`), the papers' reproduction
(:mod:`.reproduce`, :mod:`.seed000`, :mod:`.table8`) and the docs' figures. Not part of the API."""
