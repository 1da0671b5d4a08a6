-- hitch run store, schema version 2: each sample's progress along the path followed (the
-- tractor's arc length from the path's start, what is left to its end, the time that takes at
-- the estimated speed). Plain REAL columns, so that the payload keeps its layout 1 and every
-- sample stored before stays readable: in those rows they are NULL (read back as NaN: not
-- known). remaining and time to go are NULL on a closed path too (it has no end).
ALTER TABLE samples ADD COLUMN path_done_m REAL;
ALTER TABLE samples ADD COLUMN path_remaining_m REAL;
ALTER TABLE samples ADD COLUMN time_to_go_s REAL;
