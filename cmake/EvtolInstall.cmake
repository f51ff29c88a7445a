# install rules: see issue 2 (plugin SDK helper)
