"""File formats: everything that reads or writes files lives here (load_*/save_*)."""
