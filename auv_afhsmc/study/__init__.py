"""Studies: many closed-loop runs from one study file, on an engine, into one table.

``spec`` reads a study file and expands it into seeded runs, ``runs`` simulates and measures
one, ``engine`` runs the tasks (in-process or on Dask), ``table`` keeps the results (Parquet
parts, resume, the table, plots) and ``driver`` ties them together (``auv-afhsmc sweep``).
None of it imports ROS.
"""
