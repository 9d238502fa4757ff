-- Why a failed job failed, as a code a script can branch on (the error text says it in words):
-- invalid_input, data, numerical, inaccurate_solution, infeasible, internal. NULL unless failed.
ALTER TABLE jobs ADD COLUMN error_code TEXT;
