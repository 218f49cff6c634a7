# error: 2:8: 'units' must be one of file, m, cm, mm, in, found 'cms' (did you mean 'cm'?)
units: cms
version: 1
