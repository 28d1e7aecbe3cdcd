"""Files on disk: the result JSON and its schema, output paths, atomic writes."""
