set(files __init__.py
          conftest.py
          test_forces.py
          test_wall.py
          test_lees_edwards.py
          test_heyes_melrose.py
          test_verlet.py)

install(FILES ${files}
        DESTINATION ${PYTHON_SITE_INSTALL_DIR}/confsusp/pytest)
copy_files_to_build("${files}" "confsusp_pytest" "*.py")
